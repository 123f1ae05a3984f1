"""`auscult bench loop` on a host whose runtime refuses the rate: the host and compute figures it measured stay in
the result and the printout, and the refusal is said, not raised past them."""

import auscult.deploy.dry_run as dry_run
from auscult.deploy.bench_loop import format_loop_benchmark, run_loop_benchmark
from auscult.errors import ConfigError

REFUSAL = "the pipeline takes 3.44 ms per cycle (p90) here: it cannot hold 500 Hz (2.0 ms)"


def test_a_refused_dds_run_keeps_the_figures_measured_before_it(monkeypatch):
    def refuse(request):
        raise ConfigError(REFUSAL)

    monkeypatch.setattr(dry_run, "run_deploy", refuse)
    result = run_loop_benchmark("pi", seconds=1.0, host_seconds=1.0)
    assert result["dds_refused"] == REFUSAL and result["dds"] == {}
    assert result["compute"]["cycles"] == 3000 and 0 < result["compute"]["p50_ms"] <= result["compute"]["p99_ms"]
    assert result["host"]["ticks"] > 0
    text = format_loop_benchmark(result).splitlines()
    assert text[1].startswith("pipeline compute (pi, 3000 cycles") and text[2] == f"over DDS with the twin: refused, {REFUSAL}"

"""The one-time re-arm code (docs/safety.md §15): nothing kept from before the fault, wrong and used codes refused."""

import os
import time
from pathlib import Path

from auscult.deploy.rearm import FILE_POLL_CYCLES, RearmGate


def _gate(tmp_path: Path, service: bool = False) -> tuple[RearmGate, list[str]]:
    events: list[str] = []
    return RearmGate(tmp_path / "rearm", console=False, service=service, event=events.append), events


def _write(path: Path, text: str) -> None:
    path.write_text(text)
    stamp = time.time_ns() + 10_000_000  # a later mtime, whatever the filesystem's resolution
    os.utime(path, ns=(stamp, stamp))


def _polls(gate: RearmGate, not_ready: str | None = None) -> bool:
    return any([gate.poll(not_ready) for _ in range(FILE_POLL_CYCLES)])


def test_a_file_written_before_the_fault_is_never_a_re_arm(tmp_path):
    gate, events = _gate(tmp_path)
    _write(gate.file, "anything typed while tracking")
    code = gate.open()
    assert not _polls(gate)
    _write(gate.file, code)
    assert _polls(gate)
    assert events[-1] == "re-arm accepted (file)"


def test_wrong_and_replayed_codes_are_refused_and_logged(tmp_path):
    gate, events = _gate(tmp_path)
    first = gate.open()
    _write(gate.file, "000000" if first != "000000" else "111111")
    assert not _polls(gate)
    assert "wrong code" in events[-1]
    _write(gate.file, first + "\n")
    assert _polls(gate)
    gate.open()  # the next fault's code (a 1 in 16.7 million chance of being the same)
    _write(gate.file, first)
    assert not _polls(gate)
    assert "already used" in events[-1]


def test_a_right_code_while_the_arm_may_not_move_is_refused_and_stays_valid(tmp_path):
    gate, events = _gate(tmp_path)
    code = gate.open()
    _write(gate.file, code)
    assert not _polls(gate, "a foreign publisher is there")
    assert "the code stays valid" in events[-1]
    _write(gate.file, code)
    assert _polls(gate)


def test_the_service_counts_only_while_a_code_waits_and_only_in_a_dry_run(tmp_path):
    gate, events = _gate(tmp_path, service=True)
    assert gate.service_request() == (False, "nothing to re-arm")
    gate.open()
    assert not gate.poll()  # the refused request was not kept
    assert gate.service_request()[0]
    assert gate.poll()
    live, _ = _gate(tmp_path, service=False)
    live.open()
    assert not live.service_request()[0] and not live.poll()


def test_a_write_caught_halfway_is_read_again_not_refused(tmp_path):
    """A soak's operator wrote the code while the runtime looked: it read an empty file between the truncation and
    the write, and refused "wrong code ''" (the next look accepted it); an empty read is now no attempt at all."""
    gate, events = _gate(tmp_path)
    code = gate.open()
    _write(gate.file, "")
    assert not _polls(gate) and not any("refused" in e for e in events)
    _write(gate.file, code)
    assert _polls(gate)

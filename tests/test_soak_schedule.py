"""The soak's fault schedule: every kind in each round, spaced as stated, none in the run's last 15 s."""

from auscult.deploy.soak import FAULTS, FIRST_FAULT_S, GAP_S, schedule


def test_every_round_has_each_fault_once_and_gaps_stay_in_range():
    faults = schedule(10.0, seed=3)
    kinds = [f.split("@")[0] for f in faults]
    times = [float(f.split("@")[1].split(":")[0]) for f in faults]
    assert times[0] == FIRST_FAULT_S and times[-1] < 600.0 - 15.0
    assert all(GAP_S[0] - 0.1 <= b - a <= GAP_S[1] + 0.1 for a, b in zip(times, times[1:], strict=False))
    rounds = [kinds[i:i + len(FAULTS)] for i in range(0, len(kinds) - len(FAULTS) + 1, len(FAULTS))]
    assert rounds and all(sorted(r) == sorted(f.split("@")[0] for f in FAULTS) for r in rounds)
    assert schedule(10.0, seed=3) == faults and schedule(10.0, seed=4) != faults

"""One control period of N MuJoCo worlds on all cores, with the calling thread doing its share.

`mujoco.rollout`'s thread pool wakes its workers on every call while the calling thread only waits. At one call per
2 ms control step that wake-up was a large share of a step on this 2-core VM: 64 worlds × 4 substeps took 3.8–4.2 ms
in the pool and 2.7 ms here, 16 worlds 1.15–1.26 ms and 0.99–1.03 ms, 256 worlds ~11.5 ms either way (measured side
by side). Here the calling thread and helper threads take chunks of worlds from a shared counter, each chunk one
single-threaded rollout call (rollout releases the GIL), so a helper that wakes late simply takes fewer chunks.
Each world's result depends only on its own inputs, so every split gives the numbers of one call.
"""

from __future__ import annotations

import os
import threading
import weakref
from collections.abc import Sequence

import mujoco
import numpy as np
from mujoco import rollout

CHUNKS_PER_THREAD = 4
"""Chunks per thread and call: small enough to balance a late helper, large enough that the per-call Python cost
(~20 µs) stays a small share."""


class _Crew:
    """What the threads share: the chunks, one single-threaded rollout and MjData per thread, and the current job.
    The helper threads hold this, never the stepper, so dropping the stepper stops them."""

    def __init__(self, chunks: list, nominal_model: mujoco.MjModel, threads: int, control_spec: int):
        self.chunks, self.control_spec = chunks, control_spec
        self.workers = [(rollout.Rollout(nthread=0), [mujoco.MjData(nominal_model)]) for _ in range(threads)]
        self.lock = threading.Lock()
        self.finished = threading.Condition(self.lock)
        self.go = [threading.Event() for _ in range(threads - 1)]
        self.job: tuple = ()
        self.next = self.pending = 0
        self.error: BaseException | None = None
        self.stopping = False
        self.pid = os.getpid()
        self.threads = [threading.Thread(target=self._helper, args=(i + 1, go), name=f"auscult-physics-{i + 1}",
                                         daemon=True) for i, go in enumerate(self.go)]
        for thread in self.threads:
            thread.start()

    def run(self, job: tuple) -> None:
        with self.lock:  # against a concurrent stop(): either the helpers take this job, or none is posted
            stopping = self.stopping
            self.job, self.next, self.error, self.pending = job, 0, None, 0 if stopping else len(self.go)
        if stopping:  # the helpers are gone (a finalizer ran, at exit say): the caller does every chunk
            self.work(0)
            return
        for go in self.go:
            go.set()
        try:
            self.work(0)
        finally:
            with self.finished:
                self.finished.wait_for(lambda: self.pending == 0)
        if self.error is not None:
            raise self.error

    def work(self, index: int) -> None:
        runner, data = self.workers[index]
        state, control, warmstart, nstep, state_out, sensor_out = self.job
        while True:
            with self.lock:
                k = self.next
                self.next += 1
            if k >= len(self.chunks):
                return
            rows, models = self.chunks[k]
            runner.rollout(models, data, state[rows], control[rows], control_spec=self.control_spec,
                           skip_checks=True, nstep=nstep, state=state_out[rows], sensordata=sensor_out[rows],
                           initial_warmstart=warmstart[rows])

    def _helper(self, index: int, go: threading.Event) -> None:
        while True:
            go.wait()
            go.clear()
            stopping = self.stopping
            if not stopping:
                try:
                    self.work(index)
                except BaseException as error:  # re-raised in the calling thread
                    self.error = error
            # A stop may share this wake-up with a posted job, whose chunks the caller then does: release it.
            with self.finished:
                self.pending = max(0, self.pending - 1)
                self.finished.notify()
            if stopping:
                return

    def stop(self) -> None:
        with self.lock:
            self.stopping = True
        for go in self.go:
            go.set()
        if self.pid == os.getpid():  # a forked child has none of these threads
            for thread in self.threads:
                if thread is not threading.current_thread():  # a finalizer may run on a helper (its GC)
                    thread.join(timeout=1.0)


class WorldStepper:
    """Advances every world by `nstep` physics steps from its state under its controls, on `num_threads` threads
    (the calling thread included). One `step` at a time."""

    def __init__(self, models: Sequence[mujoco.MjModel], nominal_model: mujoco.MjModel, num_threads: int,
                 control_spec: int):
        n = len(models)
        if n == 0:
            raise ValueError("WorldStepper needs at least one world")
        self._threads = max(1, min(num_threads, n))
        size = n if self._threads == 1 else max(1, -(-n // (self._threads * CHUNKS_PER_THREAD)))
        self._chunks = [(slice(a, min(n, a + size)), list(models[a:a + size])) for a in range(0, n, size)]
        self._nominal, self._control_spec = nominal_model, control_spec
        self._crew: _Crew | None = None

    def step(self, state: np.ndarray, control: np.ndarray, warmstart: np.ndarray, nstep: int,
             state_out: np.ndarray, sensor_out: np.ndarray) -> None:
        """state (N, nstate), control (N, nstep, ncontrol), warmstart (N, nv) in; state_out (N, nstep, nstate) and
        sensor_out (N, nstep, nsensordata) written in place (C-contiguous float64: rollout would silently write any
        other array into a copy)."""
        for out in (state_out, sensor_out):
            if out.dtype != np.float64 or not out.flags.c_contiguous:
                raise ValueError("WorldStepper.step: outputs must be C-contiguous float64 arrays")
        crew = self._crew
        if crew is None or crew.pid != os.getpid():  # first call, or in a forked child, where no helper survived
            crew = self._crew = _Crew(self._chunks, self._nominal, self._threads, self._control_spec)
            weakref.finalize(self, crew.stop)
        crew.run((state, control, warmstart, nstep, state_out, sensor_out))


class PoolStepper:
    """The same interface on mujoco.rollout's own thread pool (the caller waits): the baseline `auscult bench sim
    --vs-pool` measures `WorldStepper` against."""

    def __init__(self, models: Sequence[mujoco.MjModel], nominal_model: mujoco.MjModel, num_threads: int,
                 control_spec: int):
        threads = max(1, min(num_threads, len(models)))
        self._models, self._control_spec = list(models), control_spec
        self._runner = rollout.Rollout(nthread=threads if threads > 1 else 0)
        self._datas = [mujoco.MjData(nominal_model) for _ in range(threads)]
        self._chunk_size = max(1, -(-len(models) // threads))

    def step(self, state: np.ndarray, control: np.ndarray, warmstart: np.ndarray, nstep: int,
             state_out: np.ndarray, sensor_out: np.ndarray) -> None:
        self._runner.rollout(self._models, self._datas, state, control, control_spec=self._control_spec,
                             skip_checks=True, nstep=nstep, state=state_out, sensordata=sensor_out,
                             initial_warmstart=warmstart, chunk_size=self._chunk_size)

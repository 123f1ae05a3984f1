"""The operator's re-arm after a fault or a stop (docs/safety.md §15): a one-time code, from this machine only.

When a response comes to rest the runtime prints a fresh code. Tracking resumes only when that code arrives from the
runtime's own console (a terminal's line) or is written into the re-arm file it watches; both need someone at this
machine. A wrong code, a code already used, or anything sent while nothing waits to be re-armed is refused and logged,
never kept: a request made while tracking cannot pre-authorise the re-arm after a fault that has not happened yet.
A dry run also answers the `/auscult/rearm` service (std_srvs/Trigger carries no code), and only while a code waits.
Anyone on the ROS domain can still publish or call services: the permission mechanism for a clinical network is
ROS 2's DDS security (SROS2 access control), see the rules.
"""

from __future__ import annotations

import os
import queue
import secrets
import sys
import threading
from collections.abc import Callable
from pathlib import Path

FILE_POLL_CYCLES = 25
"""The re-arm file is looked at once per this many polls (50 ms at 500 Hz): a stat, not a read, per look."""


class RearmGate:
    def __init__(self, file: Path, console: bool, service: bool, event: Callable[[str], None]):
        """console: read codes from stdin (a terminal); service: accept the dry run's Trigger while a code waits."""
        self.file, self.service, self._event = file, service, event
        self.code: str | None = None
        self._used: set[str] = set()
        self._file_seen = self._stamp()
        self._lines: queue.SimpleQueue[str] = queue.SimpleQueue()
        self._service_pending = False
        self._polls = 0
        if console:
            threading.Thread(target=self._read_console, daemon=True, name="auscult-rearm-console").start()

    @property
    def waiting(self) -> bool:
        return self.code is not None

    def open(self) -> str:
        """A fresh code for this rest; what came before it is history (a line typed before is refused, not kept)."""
        while not self._lines.empty():
            self._lines.get()
            self._event("re-arm refused (console): typed before the fault; a request is never kept for later")
        self.code = secrets.token_hex(3)
        self._file_seen = self._stamp()
        self._service_pending = False
        sys.stderr.write(f"\nre-arm code {self.code}: type it here or write it to {self.file}\n")
        sys.stderr.flush()
        self._event(f"re-arm code {self.code} issued ({self.file})")
        return self.code

    def poll(self, not_ready: str | None = None) -> bool:
        """True once, when the waiting code arrived and nothing keeps the arm from moving (`not_ready` says what
        does: the code then stays valid)."""
        attempts = []
        while not self._lines.empty():
            attempts.append(("console", self._lines.get()))
        self._polls += 1
        if self._polls % FILE_POLL_CYCLES == 0:
            stamp = self._stamp()
            text = self._read_file() if stamp != self._file_seen else ""
            if text.strip():  # an empty read is a write caught halfway (truncated, not yet written): look again
                self._file_seen = stamp
                attempts.append(("file", text))
        if self._service_pending:
            self._service_pending = False
            attempts.append(("service", self.code))
        for source, text in attempts:
            if self._accept(source, text, not_ready):
                return True
        return False

    def service_request(self) -> tuple[bool, str]:
        """The dry run's Trigger (from the service thread): noted only while a code waits."""
        if not self.service:
            return False, "re-arm through the runtime's console or its re-arm file"
        if self.code is None:
            self._event("re-arm refused (service): nothing to re-arm; a request is never kept for later")
            return False, "nothing to re-arm"
        self._service_pending = True
        return True, "re-arm requested"

    def _accept(self, source: str, text: str, not_ready: str | None) -> bool:
        text = text.strip()
        if self.code is None:
            self._event(f"re-arm refused ({source}): nothing to re-arm; a request is never kept for later")
        elif text == self.code and not_ready is not None:
            self._event(f"re-arm refused ({source}): {not_ready}; the code stays valid")
        elif text == self.code:
            self._used.add(self.code)
            self.code = None
            self._event(f"re-arm accepted ({source})")
            return True
        elif text in self._used:
            self._event(f"re-arm refused ({source}): code {text!r} was already used")
        else:
            self._event(f"re-arm refused ({source}): wrong code {text[:16]!r}")
        return False

    def _stamp(self) -> tuple[int, int] | None:
        try:
            st = os.stat(self.file)
        except OSError:
            return None
        return st.st_mtime_ns, st.st_size

    def _read_file(self) -> str:
        try:
            return self.file.read_text(encoding="utf-8", errors="replace")[:64]
        except OSError:
            return ""

    def _read_console(self) -> None:
        for line in sys.stdin:
            self._lines.put(line)

"""One exception type for every user-fixable input problem, so the CLI can print it as one line per problem."""

from __future__ import annotations


class ConfigError(Exception):
    """A file or value a user supplied cannot be used.

    `problems` holds one self-contained line per problem, each naming the file (when there is one), the field and
    what is wrong, so `auscult check-config` can report them all at once and exit non-zero without a traceback.
    """

    def __init__(self, problems: list[str] | str):
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        super().__init__("\n".join(self.problems))

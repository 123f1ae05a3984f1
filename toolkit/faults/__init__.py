"""Fault injection against the safety layer (docs/safety.md §10), in rooms by job: `vocabulary` (the fault names the
harness and the deploy twin share), `world` (per-world facts and the force bounds), `kinds` (each fault's profile and
what it is held to), `judging` (one episode against its stated bound), `harness` (running batches) and `report` (what
`auscult bench safety` prints). Deliberately empty: the twin imports `vocabulary` without the harness's machinery."""

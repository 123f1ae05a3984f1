"""The `auscult` command line."""

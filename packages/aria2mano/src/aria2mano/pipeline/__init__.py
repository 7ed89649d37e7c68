"""The per-recording processing stages (docs/formats.md §5) and the dataset export (§6)."""

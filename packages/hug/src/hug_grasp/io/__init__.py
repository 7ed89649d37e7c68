"""Readers and writers of the on-disk formats (docs/formats.md)."""

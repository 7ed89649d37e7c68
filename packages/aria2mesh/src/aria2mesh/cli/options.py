"""Option classes shared by the command groups."""

from __future__ import annotations

import click


class RenamedOption(click.Option):
    """An option whose last name is its old spelling: accepted, but left out of ``--help``
    (kept for one release; the CHANGELOG says so)."""

    def get_help_record(self, ctx: click.Context) -> tuple[str, str] | None:
        shown, self.opts = self.opts, self.opts[:-1]
        try:
            return super().get_help_record(ctx)
        finally:
            self.opts = shown

"""Object sources: the procedural library and importers of existing object sets."""

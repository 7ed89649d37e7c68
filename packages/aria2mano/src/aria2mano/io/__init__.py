"""On-disk formats written and read by aria2mano."""

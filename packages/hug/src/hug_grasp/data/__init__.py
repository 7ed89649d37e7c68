"""Reading aria2mano datasets into training samples."""

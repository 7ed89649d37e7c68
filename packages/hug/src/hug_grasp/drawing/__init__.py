"""Pictures of predictions: the overlay on the image and the 3-D view."""

"""Fitting MANO to tracked hand landmarks."""

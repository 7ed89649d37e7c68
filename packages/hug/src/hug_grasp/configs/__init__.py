"""Shipped training configurations: the paper's ablations as ``hug.train_config`` JSON files."""

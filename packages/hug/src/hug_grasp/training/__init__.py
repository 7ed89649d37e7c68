"""Training: target normalisation, the flow-matching loss, the loop."""

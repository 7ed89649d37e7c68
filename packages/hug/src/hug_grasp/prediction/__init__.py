"""The grasp predictors (the model on either engine, the heuristic), their loading, ranking
and outputs."""

"""The review web app: step through a processed recording, fix prompts, approve."""

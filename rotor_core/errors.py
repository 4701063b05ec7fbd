"""Errors every layer raises (a module of its own, so the model's description need not import the parameters)."""


class ModelError(ValueError):
    """Parameters that are each in range but together make a model that cannot run (the CLI exits 2 with this
    message, the dashboard refuses the value)."""

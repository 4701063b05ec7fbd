"""Errors every layer raises (a module of its own, so the model's description need not import the parameters)."""


class ModelError(ValueError):
    """Parameters that are each in range but together make a model that cannot run (the CLI exits 2 with this
    message, the dashboard refuses the value)."""


def excerpt(text: str, limit: int = 400) -> str:
    """``text`` (a refusal) with every bracketed run longer than 80 characters cut to its start and its length,
    then the whole cut to ``limit``: a refusal quotes a short excerpt of the offending value, never all of it
    (a 140,000-value list came back whole: 420 kB on stderr)."""
    import re

    def cut(m: re.Match) -> str:
        run = m.group(0)
        return f"{run[:40]}... ({len(run):,} characters)"

    text = re.sub(r"[\[(][^\[\]()]{80,}[\])]?", cut, str(text))
    return text if len(text) <= limit else text[: limit - 30] + f"... ({len(text):,} characters)"

"""The package's version, from one source: pyproject.toml, read back from the installed metadata (a module of
its own, so a module that stamps files with it does not import the whole package above it)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("rotor-core")
except PackageNotFoundError:  # a checkout used without installing
    __version__ = "0+unknown"

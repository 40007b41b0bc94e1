"""The package version (a leaf module: the URDF writer and the CLI read it without importing the package)."""

__version__ = "0.1.0"

"""Helpers every layer may use: argument checks, atomic file writes, the report table, types, the version."""

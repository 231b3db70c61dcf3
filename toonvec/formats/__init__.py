"""Exporters: one backend per output format."""

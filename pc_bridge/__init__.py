"""PC bridge for the exo-digit controller: console, telemetry, reference streaming, plots."""

__version__ = "0.1.0"

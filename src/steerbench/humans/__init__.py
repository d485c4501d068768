"""Simulated and real humans: when they take over (gates), how (corrective policies), the panel, fitting."""

"""Analyses of intervention data: onset prediction metrics, the progress score."""

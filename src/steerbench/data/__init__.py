"""Demonstrations in robomimic HDF5 layout: writer, reader, scripted demo collection."""

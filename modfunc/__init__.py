"""Modulating functions (SMF, JMF, FMF, HMF) as FIR filters and filter banks."""

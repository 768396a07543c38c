"""Benchmarks of ``aslb-coop bench``: lumped vs distributed EoM, coupled QP, walking QPs, MPCs."""

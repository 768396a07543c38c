"""The fast-slow controllers: NMPC (CasADi, RTI), implicit LMPC (ProxSuite), task priority
(75)-(84), references, fallback, the governor, the cooperating rover."""

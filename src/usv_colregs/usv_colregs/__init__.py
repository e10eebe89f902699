"""
CPA/TCPA risk, COLREGs encounter classification and roles, compliance evaluator; the colregs node
(Sun et al. 2018, Sect. IV).

The core is ROS-free (numpy only): :mod:`.config` (``ColregsConfig``), :mod:`.cpa` (eq. 11-12),
:mod:`.encounter` (eq. 13, Sect. IV-A, ``EncounterTracker``, ``required_action``), :mod:`.evaluator`
(rule verdicts over a recorded run) and :mod:`.cli` (``usv-cas evaluate``, ``usv-cas colregs``).
"""

"""
CPA/TCPA risk, COLREGs encounter classification and roles, compliance evaluator; the colregs node
(Sun et al. 2018, Sect. IV).
"""

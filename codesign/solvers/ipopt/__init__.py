"""codesign.solvers.ipopt: co-design and fixed-design trajectory optimisation as one sparse NLP
for IPOPT (layout, derivatives, iteration relay)."""

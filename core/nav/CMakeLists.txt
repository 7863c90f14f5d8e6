# Layer 'nav': sources are added by its implementation.

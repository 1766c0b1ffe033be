"""quanta's built-in bonded-particle method (BPM): discs, bonds, contacts, damping, genesis."""

# bench: see issues

# examples: see issues

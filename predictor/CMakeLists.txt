# predictor: see issues

"""Two-stage grasp detector (Chu et al. 2018 style): data, model, training, export."""

"""The learned image codec: int8 edge encoder, rANS latent coding, float decoder."""

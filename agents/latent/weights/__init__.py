"""Data only: the shipped program-VAE weights (vae.pt), their record and held-out set."""

"""Motion dictionary: windows, the sparse autoencoder, sparse coding, DMPs and skills."""

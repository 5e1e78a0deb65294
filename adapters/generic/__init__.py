"""Generic adapter: drives any serial-chain platform that has no controller of its own."""

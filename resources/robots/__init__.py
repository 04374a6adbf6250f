"""Robot descriptions, one package per robot (MJCF beside its asset module)."""

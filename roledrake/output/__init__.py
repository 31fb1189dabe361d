"""What a run leaves: result files written whole, figures, the Meshcat
scene and its HTML recording, provenance and progress."""

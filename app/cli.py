"""rolecall command line (filled in by the app issue)."""

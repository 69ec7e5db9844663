"""edgegrasp training, export and evaluation (Debian's /usr/bin/python3 with torch 1.13)."""

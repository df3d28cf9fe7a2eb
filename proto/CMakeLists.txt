# proto/: see proto/README.md

# tools/: command-line programs over libmiketalk.

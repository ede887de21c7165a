# Tests of ui/ (label ui): one test file per source file, mirroring its path.

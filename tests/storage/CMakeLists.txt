# Tests of storage/ (label storage): one test file per source file, mirroring its path.

# Tests of app/ (label app): one test file per source file, mirroring its path.

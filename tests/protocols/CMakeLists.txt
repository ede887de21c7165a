# Tests of protocols/ (label protocols): one test file per source file, mirroring its path.

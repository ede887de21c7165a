# Tests of device/ (label device): one test file per source file, mirroring its path.
add_subdirectory(dds)

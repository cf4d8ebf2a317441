"""Python helpers that drive the UuvTmvSeparation FMU through FMPy."""

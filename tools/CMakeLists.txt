# The report module (metrics, error maps, curves, writers) and the aoval CLI that joins the modules.
add_subdirectory(report)
add_subdirectory(aoval)

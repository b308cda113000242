# End-to-end tests. Each area keeps its own folder; the export stage adds its
# tests here when merged.
add_subdirectory(wind)

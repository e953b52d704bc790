set_property(DIRECTORY PROPERTY LABELS report)

set_property(DIRECTORY PROPERTY LABELS reference)

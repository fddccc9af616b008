"""Tables and figures of the reports (pure: frames in, strings and figures out)."""

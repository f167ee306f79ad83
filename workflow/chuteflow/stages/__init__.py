"""The stage entries the workflow scripts call: each reads its inputs, runs the science
module's pure functions, logs, stamps provenance and writes its output atomically.  The
science (profile, fits, model, ngf) never sees a file path."""

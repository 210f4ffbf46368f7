# tools/sim: see the module README or header comments.

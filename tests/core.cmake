# Tests of the core (behaviors model, scheduler, simulator, CLI).

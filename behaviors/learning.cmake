# Sources of single-shot learning, added to robosched_behaviors.
target_sources(robosched_behaviors PRIVATE)

behavior: job
states: [ready, done

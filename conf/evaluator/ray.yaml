# Ray actors (the optional `ray` extra); ray_address: auto joins a running cluster, null starts a local Ray.
backend: ray
ray_address: null

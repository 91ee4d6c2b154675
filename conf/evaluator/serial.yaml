# Everything in the training process: debugging, tests.
backend: serial

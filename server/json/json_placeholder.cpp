namespace brdfmap {}

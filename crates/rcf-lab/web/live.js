// live page: see serve

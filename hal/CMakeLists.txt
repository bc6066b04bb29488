# hal: the SEA hardware abstraction and the simulated Domo

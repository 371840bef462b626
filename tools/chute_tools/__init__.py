"""chute's Python tools: figures and the comparison with the paper, drawn from run folders."""

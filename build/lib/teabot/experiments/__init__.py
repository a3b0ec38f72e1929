"""The paper's studies: the tea-making adversarial sweep and the classic-control one."""

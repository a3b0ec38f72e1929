"""The task state read off the physics: the six bits and the models behind them.

- :mod:`.readout`: what is in the cup, the containment test of the props' volumes, the bits;
- :mod:`.kettle`: the latching switch, the heater and the particles' temperatures (``water_hot``);
- :mod:`.stirring`: the spoon tip's angle around the cup's axis (``stirred``).
"""

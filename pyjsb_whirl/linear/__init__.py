"""The linear coupled model, between the JSBSim layer and the studies.

* :mod:`~pyjsb_whirl.linear.assembly` - the whole aircraft at one speed as a
  descriptor system (airframe, nacelles, their loads);
* :mod:`~pyjsb_whirl.linear.structures` - the controller structures, one module
  each (:mod:`~pyjsb_whirl.linear.structures.paper`, :mod:`~pyjsb_whirl.linear.structures.per_side`):
  the FCS system's laws as blocks joined by signal names, and their design variables;
  :mod:`~pyjsb_whirl.linear.controllers` the block of the structure in force;
* :mod:`~pyjsb_whirl.linear.modes` - every eigenvalue named, modes tracked
  across speeds;
* :mod:`~pyjsb_whirl.linear.margins` - loop-at-a-time return ratios and margins;
* :mod:`~pyjsb_whirl.linear.analysis` - against airspeed: critical speeds, the
  aircraft's boundary, root loci;
* :mod:`~pyjsb_whirl.linear.bounds` - modal controllability and the LQR bound;
* :mod:`~pyjsb_whirl.linear.gust_linear` - the response to turbulence;
* :mod:`~pyjsb_whirl.linear.linear_export` - the model in a ``.mat`` or ``.npz`` file.
"""

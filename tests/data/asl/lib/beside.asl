beside.

# onboard/drivers: see the module README or header comments.

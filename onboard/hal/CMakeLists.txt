# onboard/hal: see the module README or header comments.

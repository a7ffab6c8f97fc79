"""integrator"""
